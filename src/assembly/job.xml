<assembly xmlns="http://maven.apache.org/ASSEMBLY/2.1.0"
          xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
          xsi:schemaLocation="http://maven.apache.org/ASSEMBLY/2.1.0 https://maven.apache.org/xsd/assembly-2.1.0.xsd">
  <!-- Hadoop's classic job-jar layout: classes at the top, dependencies in lib/ (RunJar and the
       MapReduce task class path both add job.jar/lib/*). Hadoop itself (and Jackson, which Hadoop
       ships) come from the cluster. -->
  <id>job</id>
  <formats><format>jar</format></formats>
  <includeBaseDirectory>false</includeBaseDirectory>
  <fileSets>
    <fileSet>
      <directory>${project.build.outputDirectory}</directory>
      <outputDirectory>/</outputDirectory>
    </fileSet>
  </fileSets>
  <dependencySets>
    <dependencySet>
      <outputDirectory>lib</outputDirectory>
      <useProjectArtifact>false</useProjectArtifact>
      <includes>
        <include>org.jocl:jocl</include>
        <include>info.picocli:picocli</include>
        <!-- volmr tradeoff: the CSV table and the plot -->
        <include>org.apache.commons:commons-csv</include>
        <include>org.jfree:jfreechart</include>
        <!-- import of TIFF image stacks: TwelveMonkeys ImageIO and its common libraries -->
        <include>com.twelvemonkeys.imageio:*</include>
        <include>com.twelvemonkeys.common:*</include>
        <!-- progress bars on the client's terminal (a cluster's own jline 3.9, when first, leaves plain lines) -->
        <include>me.tongfei:progressbar</include>
        <include>org.jline:jline-terminal</include>
        <include>org.jline:jline-native</include>
      </includes>
    </dependencySet>
  </dependencySets>
</assembly>
