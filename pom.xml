<?xml version="1.0" encoding="UTF-8"?>
<project xmlns="http://maven.apache.org/POM/4.0.0"
         xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
         xsi:schemaLocation="http://maven.apache.org/POM/4.0.0 https://maven.apache.org/xsd/maven-4.0.0.xsd">
  <modelVersion>4.0.0</modelVersion>

  <groupId>org.volmr</groupId>
  <artifactId>volmr</artifactId>
  <version>0.1.0-SNAPSHOT</version>
  <packaging>jar</packaging>
  <name>VolMR</name>
  <description>Volume rendering as a Hadoop MapReduce batch job with OpenCL kernels (JOCL)</description>

  <properties>
    <maven.compiler.release>17</maven.compiler.release>
    <project.build.sourceEncoding>UTF-8</project.build.sourceEncoding>
    <hadoop.version>3.5.0</hadoop.version>
    <jocl.version>2.0.5</jocl.version>
    <picocli.version>4.7.7</picocli.version>
    <junit.version>5.14.5</junit.version>
    <main.class>org.volmr.cli.VolmrTool</main.class>
    <!-- build folder; override with -Dvolmr.build.dir=... to keep parallel builds apart -->
    <volmr.build.dir>${project.basedir}/target</volmr.build.dir>
    <!-- test JVMs run at once (1C: one per core); override with -Dvolmr.test.forks=N -->
    <volmr.test.forks>1C</volmr.test.forks>
  </properties>

  <dependencyManagement>
    <dependencies>
      <dependency>
        <groupId>org.junit</groupId>
        <artifactId>junit-bom</artifactId>
        <version>${junit.version}</version>
        <type>pom</type>
        <scope>import</scope>
      </dependency>
      <!-- pins Hadoop's own third-party versions (Jackson, Guava, ...) -->
      <dependency>
        <groupId>org.apache.hadoop</groupId>
        <artifactId>hadoop-project</artifactId>
        <version>${hadoop.version}</version>
        <type>pom</type>
        <scope>import</scope>
      </dependency>
    </dependencies>
  </dependencyManagement>

  <dependencies>
    <!-- compile scope so the standalone jar carries it; the job jar for `hadoop jar` leaves it out -->
    <dependency>
      <groupId>org.apache.hadoop</groupId>
      <artifactId>hadoop-client</artifactId>
      <version>${hadoop.version}</version>
      <!-- jline 3.9 (all-in-one) serves only YARN's container shell; progressbar brings jline-terminal 3.29 -->
      <exclusions>
        <exclusion>
          <groupId>org.jline</groupId>
          <artifactId>jline</artifactId>
        </exclusion>
      </exclusions>
    </dependency>
    <dependency>
      <groupId>org.jocl</groupId>
      <artifactId>jocl</artifactId>
      <version>${jocl.version}</version>
    </dependency>
    <dependency>
      <groupId>info.picocli</groupId>
      <artifactId>picocli</artifactId>
      <version>${picocli.version}</version>
    </dependency>
    <dependency>
      <groupId>com.fasterxml.jackson.core</groupId>
      <artifactId>jackson-databind</artifactId>
    </dependency>

    <!-- tradeoff: the CSV table (version pinned by hadoop-project) and the scatter plot -->
    <dependency>
      <groupId>org.apache.commons</groupId>
      <artifactId>commons-csv</artifactId>
    </dependency>
    <dependency>
      <groupId>org.jfree</groupId>
      <artifactId>jfreechart</artifactId>
      <version>1.5.6</version>
    </dependency>

    <!-- progress bars on a terminal (render, import, tradeoff) -->
    <dependency>
      <groupId>me.tongfei</groupId>
      <artifactId>progressbar</artifactId>
      <version>0.10.2</version>
    </dependency>

    <!-- image stacks: TIFF slices (the JDK's ImageIO reads PNG); registered through META-INF/services -->
    <dependency>
      <groupId>com.twelvemonkeys.imageio</groupId>
      <artifactId>imageio-tiff</artifactId>
      <version>3.12.0</version>
    </dependency>

    <!-- logging binding for the standalone jar (Hadoop ships its own on a cluster) -->
    <dependency>
      <groupId>org.slf4j</groupId>
      <artifactId>slf4j-reload4j</artifactId>
    </dependency>

    <dependency>
      <groupId>org.junit.jupiter</groupId>
      <artifactId>junit-jupiter</artifactId>
      <scope>test</scope>
    </dependency>
    <dependency>
      <!-- package dependency rules (ArchitectureTest) -->
      <groupId>com.tngtech.archunit</groupId>
      <artifactId>archunit</artifactId>
      <version>1.4.1</version>
      <scope>test</scope>
    </dependency>
    <dependency>
      <groupId>org.apache.hadoop</groupId>
      <artifactId>hadoop-minicluster</artifactId>
      <version>${hadoop.version}</version>
      <scope>test</scope>
      <!-- jline 3.9 (all-in-one) serves only YARN's container shell; progressbar brings jline-terminal 3.29 -->
      <exclusions>
        <exclusion>
          <groupId>org.jline</groupId>
          <artifactId>jline</artifactId>
        </exclusion>
      </exclusions>
    </dependency>
  </dependencies>

  <build>
    <directory>${volmr.build.dir}</directory>
    <resources>
      <resource>
        <directory>src/main/resources</directory>
      </resource>
      <resource>
        <directory>src/main/native/kernels</directory>
        <targetPath>org/volmr/kernels</targetPath>
      </resource>
    </resources>
    <pluginManagement>
      <plugins>
        <plugin><groupId>org.apache.maven.plugins</groupId><artifactId>maven-jar-plugin</artifactId><version>3.4.2</version></plugin>
        <plugin><groupId>org.apache.maven.plugins</groupId><artifactId>maven-resources-plugin</artifactId><version>3.3.1</version></plugin>
        <plugin><groupId>org.apache.maven.plugins</groupId><artifactId>maven-clean-plugin</artifactId><version>3.4.0</version></plugin>
        <plugin><groupId>org.apache.maven.plugins</groupId><artifactId>maven-install-plugin</artifactId><version>3.1.3</version></plugin>
      </plugins>
    </pluginManagement>
    <plugins>
      <plugin>
        <groupId>org.apache.maven.plugins</groupId>
        <artifactId>maven-compiler-plugin</artifactId>
        <version>3.13.0</version>
        <configuration>
          <release>17</release>
          <compilerArgs><arg>-Xlint:unchecked</arg></compilerArgs>
        </configuration>
      </plugin>
      <plugin>
        <groupId>org.apache.maven.plugins</groupId>
        <artifactId>maven-surefire-plugin</artifactId>
        <version>3.5.4</version>
        <!-- one JVM per core, each running many test classes in turn: they share the JVM's OpenCL
             context and the programs it built (unit tests start no cluster, so no Hadoop static
             state needs a JVM of its own); all share PoCL's kernel cache in the user's cache folder, so
             a kernel compiled by one is found by the others (a cache per JVM compiled each kernel in
             every JVM: PacketKernelTest took 334 s instead of 93 s, docs/design.md) -->
        <configuration>
          <forkCount>${volmr.test.forks}</forkCount>
          <reuseForks>true</reuseForks>
          <argLine>-Xmx2g</argLine>
          <environmentVariables>
            <JAVA_HOME>${java.home}</JAVA_HOME>
            <!-- keeps the JVM's signal handlers when PoCL's LLVM installs its own (org.volmr.cl.SignalChaining) -->
            <LD_PRELOAD>${java.home}/lib/libjsig.so</LD_PRELOAD>
          </environmentVariables>
          <systemPropertyVariables>
            <volmr.test.dir>${project.build.directory}/test-work</volmr.test.dir>
            <!-- the fixed tuning: no test pays a device calibration unless it asks for one (org.volmr.cl.DeviceTuning) -->
            <volmr.cl.tuning.enabled>false</volmr.cl.tuning.enabled>
          </systemPropertyVariables>
        </configuration>
      </plugin>
      <plugin>
        <groupId>org.apache.maven.plugins</groupId>
        <artifactId>maven-failsafe-plugin</artifactId>
        <version>3.5.4</version>
        <!-- each cluster test class in a JVM of its own (Hadoop's mini clusters leave static state
             behind), one per core at once; each class has its own folder and cluster name -->
        <configuration>
          <forkCount>${volmr.test.forks}</forkCount>
          <reuseForks>false</reuseForks>
          <argLine>-Xmx2g</argLine>
          <environmentVariables>
            <JAVA_HOME>${java.home}</JAVA_HOME>
            <!-- keeps the JVM's signal handlers when PoCL's LLVM installs its own (org.volmr.cl.SignalChaining) -->
            <LD_PRELOAD>${java.home}/lib/libjsig.so</LD_PRELOAD>
          </environmentVariables>
          <systemPropertyVariables>
            <volmr.test.dir>${project.build.directory}/it-work</volmr.test.dir>
            <volmr.cl.tuning.enabled>false</volmr.cl.tuning.enabled>
          </systemPropertyVariables>
          <!-- run against the classes, not the shaded jar -->
          <classesDirectory>${project.build.outputDirectory}</classesDirectory>
        </configuration>
        <executions>
          <execution>
            <goals>
              <goal>integration-test</goal>
              <goal>verify</goal>
            </goals>
          </execution>
        </executions>
      </plugin>
      <!-- standalone jar for `java -jar` (everything, Hadoop included) -->
      <plugin>
        <groupId>org.apache.maven.plugins</groupId>
        <artifactId>maven-shade-plugin</artifactId>
        <version>3.6.0</version>
        <executions>
          <execution>
            <phase>package</phase>
            <goals><goal>shade</goal></goals>
            <configuration>
              <shadedArtifactAttached>true</shadedArtifactAttached>
              <shadedClassifierName>standalone</shadedClassifierName>
              <createDependencyReducedPom>false</createDependencyReducedPom>
              <filters>
                <filter>
                  <artifact>*:*</artifact>
                  <excludes>
                    <exclude>META-INF/*.SF</exclude>
                    <exclude>META-INF/*.DSA</exclude>
                    <exclude>META-INF/*.RSA</exclude>
                    <exclude>module-info.class</exclude>
                    <exclude>META-INF/versions/*/module-info.class</exclude>
                  </excludes>
                </filter>
              </filters>
              <transformers>
                <transformer implementation="org.apache.maven.plugins.shade.resource.ServicesResourceTransformer"/>
                <transformer implementation="org.apache.maven.plugins.shade.resource.ManifestResourceTransformer">
                  <mainClass>${main.class}</mainClass>
                </transformer>
              </transformers>
            </configuration>
          </execution>
        </executions>
      </plugin>
      <!-- thin job jar for `hadoop jar`: our classes plus lib/ with the non-Hadoop dependencies -->
      <plugin>
        <groupId>org.apache.maven.plugins</groupId>
        <artifactId>maven-assembly-plugin</artifactId>
        <version>3.7.1</version>
        <executions>
          <execution>
            <id>job-jar</id>
            <phase>package</phase>
            <goals><goal>single</goal></goals>
            <configuration>
              <descriptors><descriptor>src/assembly/job.xml</descriptor></descriptors>
              <archive>
                <manifest><mainClass>${main.class}</mainClass></manifest>
              </archive>
            </configuration>
          </execution>
        </executions>
      </plugin>
    </plugins>
  </build>
</project>
